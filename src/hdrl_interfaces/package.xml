<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hdrl_interfaces</name>
  <version>0.1.0</version>
  <description>What the uav_sim, iot_field and planner nodes agree on: map and cell codes, parameter dataclasses, config loader and validation, scenario loading and fingerprint, the topic table, lockstep records, node runtime helpers</description>
  <maintainer email="maintainers@example.invalid">uav-hdrl maintainers</maintainer>
  <license>Apache-2.0</license>
  <!-- everything the package imports (test/test_package_lint.py checks it); no package of this
       project: uav_sim, iot_field and hdrl_planner depend on this one (tests/planner/test_layers.py) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

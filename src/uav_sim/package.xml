<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>uav_sim</name>
  <version>0.1.0</version>
  <description>UAV simulator core (grid world, kinematics, energy eq. 7) and its ROS 2 node</description>
  <maintainer email="maintainers@example.invalid">uav-hdrl maintainers</maintainer>
  <license>Apache-2.0</license>
  <!-- everything the package imports (test/test_package_lint.py checks it); of this project's
       packages only hdrl_interfaces (tests/planner/test_layers.py: never hdrl_planner, nor the other core) -->
  <exec_depend>hdrl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

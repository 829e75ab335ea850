<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hdrl_planner</name>
  <version>0.1.0</version>
  <description>Mission logic, rewards, observation, reference and learned policies (TBH-DDPG), planner node, CLI</description>
  <maintainer email="maintainers@example.invalid">uav-hdrl maintainers</maintainer>
  <license>Apache-2.0</license>
  <!-- everything the package imports (test/test_package_lint.py checks it); python3-*-pip keys
       are pip-installed by rosdep (docker/Dockerfile installs them pinned into its venv instead) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>hdrl_interfaces</exec_depend>
  <exec_depend>uav_sim</exec_depend>
  <exec_depend>iot_field</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- launch/bringup.launch.py (ros2 launch only; hdrl bringup needs neither) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pytorch-pip</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- hdrl reproduce schedules its trials on Ray Tune (imported inside functions only) -->
  <exec_depend>python3-ray-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

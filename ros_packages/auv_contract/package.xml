<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_contract</name>
  <version>0.1.0</version>
  <description>The REMUS-100 graph's shared contract: topic names, message types, QoS, frames, units and sign conventions, typed and ranged parameter records, the CDR fast path, and the shared ROS kit (QoS profiles, parameter declaration from config dataclasses, the spin and stop runner, the node command line).</description>
  <maintainer email="maintainers@remus-spiral-autopilot.example.org">remus-spiral-autopilot maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

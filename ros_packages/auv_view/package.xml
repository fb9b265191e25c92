<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_view</name>
  <version>0.1.0</version>
  <description>Live view of the REMUS-100 graph for Foxglove: frame transforms (ENU and NED twins), hull model, desired and actual paths, tracking errors and fin angles over the Foxglove WebSocket protocol.</description>
  <maintainer email="maintainers@remus-spiral-autopilot.example.org">remus-spiral-autopilot maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>auv_contract</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

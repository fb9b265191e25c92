<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_score</name>
  <version>0.1.0</version>
  <description>auv-score: scores any vehicle's rosbag2 bags (MCAP or sqlite3, NED or ENU odometry, references from the bag or a profile) with the paper's Eq. 12 metric set and fitness, with the run summary and figures; no rclpy.</description>
  <maintainer email="maintainers@remus-spiral-autopilot.example.org">remus-spiral-autopilot maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>auv_contract</exec_depend>
  <exec_depend>guidance_node</exec_depend>
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

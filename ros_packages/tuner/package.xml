<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tuner</name>
  <version>0.1.0</version>
  <description>auv-tuner: runs the REMUS-100 spiral dive as a recorded ROS 2 graph and scores it with auv_score (the paper's Eq. 12; also its score command), tunes the controllers with HPSO over graph runs, and reproduces the paper's results.</description>
  <maintainer email="maintainers@remus-spiral-autopilot.example.org">remus-spiral-autopilot maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>auv_contract</exec_depend>
  <exec_depend>auv_sim_node</exec_depend>
  <exec_depend>auv_control_node</exec_depend>
  <exec_depend>guidance_node</exec_depend>
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>auv_launch</exec_depend>
  <exec_depend>auv_view</exec_depend>
  <exec_depend>auv_score</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

# rosdep keys that this repository's package.xml files use and rosdistro does not define (yet).
# Add them to a ROS install once (docs/ros_install.md):
#   echo "yaml file://$PWD/ros_packages/rosdep.yaml" | \
#     sudo tee /etc/ros/rosdep/sources.list.d/50-remus-spiral-autopilot.list && rosdep update
# Names follow rosdistro's convention: "-pip" keys are installed with pip.
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-mcap-ros2-support-pip:
  debian:
    pip:
      packages: [mcap-ros2-support]
  ubuntu:
    pip:
      packages: [mcap-ros2-support]
python3-zstandard:
  debian: [python3-zstandard]
  ubuntu: [python3-zstandard]
python3-lz4:
  debian: [python3-lz4]
  ubuntu: [python3-lz4]
python3-foxglove-sdk-pip:
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]

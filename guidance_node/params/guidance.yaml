# Guidance node parameters (python -m guidance_node). The values are the paper's mission (Sect. 4):
# depth ramped 0 -> 30 m and yaw 0 -> 720 deg (4 pi rad, unwrapped) over 300 s.
/**:
  ros__parameters:
    depth_start: 0.0
    depth_end: 30.0
    depth_ramp_start: 0.0
    depth_ramp_duration: 300.0
    yaw_start: 0.0
    yaw_end: 12.566370614359172
    yaw_ramp_start: 0.0
    yaw_ramp_duration: 300.0

# Search ranges of the gyro rate damping (auv_control_node.axis: yaw_rate_damping on the heading
# node, pitch_rate_damping on the depth node) when a tuning searches it (auv-tuner tune
# --damping; tuner.search.space.build_space(..., damping=True)), this project's, not the paper's:
# the fin gets k times the Euler rate error on top of the law, 0 meaning off.
source: >-
  This project (not the paper). The gain check (auv_control_node.safety) at the cruise puts the
  useful damping of the working sets near 0.5-10 rad/(rad/s): beyond 20-25 (every working set) the
  sampled loop at 20 Hz goes unstable (a 13.8 deg fin for 0.7 deg/s of rate), and the check
  refuses it; the upper end reaches that edge so the search can find it.
note: >-
  Sections name the controller node's axis whose run settings (AxisConfig fields) they hold.
heading:
  yaw_rate_damping: [0.0, 25.0]
depth:
  pitch_rate_damping: [0.0, 25.0]

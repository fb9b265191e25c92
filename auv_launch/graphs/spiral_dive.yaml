# The default graph: the paper's spiral-dive mission with the SIFOFLC autopilot (the working
# cascade set, auv_control_node/params/sifoflc_cascade.yaml; docs/stability.md says why not Table 3),
# recorded to a bag. Run it with
#   python -m auv_launch auv_launch/graphs/spiral_dive.yaml --run-dir runs/dive1 [--mode composed] \
#       [-p auv_sim.end_time:=60.0]
# Schema: auv_launch/description.py. Paths are relative to this file or pkg://<package>/<path>.
# Process mode starts each node as `python -m <module> --ros-args -r __node:=<name>
# --params-file <file> ... -p <name>:=<value> ...`; composed mode builds the same classes in one
# process with the same arguments.
name: spiral_dive
description: REMUS-100 spiral dive, lockstep simulator, guidance, heading and depth SIFOFLC, recorder
nodes:
  auv_sim:
    class: auv_sim_node.ros.node:SimNode
    module: auv_sim_node
    param_files: [pkg://auv_sim_node/params/sim.yaml]
    parameters:
      exit_on_finish: true # process mode: the sim's exit (0 finished, 3 fault) ends the graph
      min_subscribers: 5 # guidance, heading, depth (odom_ned) + recorder (odom, odom_ned)
      wait_recorder: true # tick k+1 only after recorder/ack of tick k: the bag holds every tick
    ends_graph: true
  guidance:
    class: guidance_node.ros.node:GuidanceNode
    module: guidance_node
    param_files: [pkg://guidance_node/params/guidance.yaml]
  heading_controller:
    class: auv_control_node.ros.node:HeadingControllerNode
    module: auv_control_node
    args: [heading] # python -m auv_control_node heading --ros-args ...
    param_files: # every type's working set, so a runtime swap finds its gains; the last wins
      - pkg://auv_control_node/params/fopid_cascade.yaml
      - pkg://auv_control_node/params/ts_flc_cascade.yaml
      - pkg://auv_control_node/params/sifoflc_cascade.yaml
  depth_controller:
    class: auv_control_node.ros.node:DepthControllerNode
    module: auv_control_node
    args: [depth] # python -m auv_control_node depth --ros-args ...
    param_files: # every type's working set, so a runtime swap finds its gains; the last wins
      - pkg://auv_control_node/params/fopid_cascade.yaml
      - pkg://auv_control_node/params/ts_flc_cascade.yaml
      - pkg://auv_control_node/params/sifoflc_cascade.yaml
  recorder:
    class: auv_bag.ros.recorder_node:RecorderNode
    module: auv_bag
    parameters:
      output: ${run_dir}/spiral_dive.mcap # needs --run-dir (or --without recorder)
    drains: true # after the sim finishes, the recorder catches the last tick and stops itself

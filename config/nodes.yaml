# ROS 2 parameter file for running the nodes one by one:
#   rotor-twin node simulator   --ros-args --params-file config/nodes.yaml
#   rotor-twin node diagnostics --ros-args --params-file config/nodes.yaml
#   rotor-twin node recorder    --ros-args --params-file config/nodes.yaml
# (paths are relative to the folder you start the node in)
rotor_twin_simulator:
  ros__parameters:
    scenario: config/default.yaml
    duration: 20.0          # simulated seconds; <= 0: the scenario's
    pacing: realtime        # realtime | fast
    speedup: 1.0            # simulated s per wall s when realtime
    wait_for_subscribers: 0 # start publishing once this many nodes subscribe to the signals
rotor_twin_diagnostics:
  ros__parameters:
    scenario: config/default.yaml
    warm_up: true           # run every analysis once before subscribing (no first-update stall)
    scenario_wait: 2.0      # s: hold signal blocks that arrive before the latched scenario
    use_sim_time: true
rotor_twin_recorder:
  ros__parameters:
    output: runs/manual_bag
    use_sim_time: true
    flush_period: 0.5

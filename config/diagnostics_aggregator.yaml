# The onboard stack's /diagnostics grouped on /diagnostics_agg (diagnostic_aggregator's aggregator_node, started by
# launch/diagnostics.launch from sim.launch and vehicle.launch): one group per part of the chain, each as bad as
# its worst nodelet. `rosdiagnostic` prints it; rqt_robot_monitor shows it. A status matches a group when its name
# (the nodelet's name, then its task) contains one of the group's names.
pub_rate: 10.0                   # [Hz] of the node's clock (sim time in simulation)
base_path: ''                    # groups at the top: /Estimation, /Control, ...
analyzers:
  estimation:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Estimation
    contains: ['wrench_estimator']
    timeout: 5.0                 # [s] a nodelet silent this long is STALE
  control:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Control
    contains: ['impedance_controller']
    timeout: 5.0
  actuation:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Actuation
    contains: ['allocator']
    timeout: 5.0
  perception:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Perception
    contains: ['surface_estimator']
    timeout: 5.0
  planning:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Planning
    contains: ['surface_planner', 'ndt_mapper']
    timeout: 5.0
  sim:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Sim
    contains: ['plant_sim']
    timeout: 5.0

"""The pursuit-evasion application, above the algorithm (:mod:`sb3_maddpg.maddpg`, :mod:`sb3_maddpg.common`) and below
deploy (:mod:`sb3_maddpg.deploy`): run configs (``run_config``, ``config_checks``, ``safe_expressions``), training
runs (``training``, the evader-strength ``curriculum`` callback), the paper's evaluation protocol (``evaluation``,
``aggregate``), recording and plotting, the pursuer policies evaluation, recording and deploy drive (``policies``)
and model loading without unpickling (``safe_loading``)."""

"""What an algorithm shares, below :mod:`sb3_maddpg.maddpg`: replay buffers (``buffers``), exploration noise
(``noise``), stacked torch layers (``torch_layers``), space and device helpers (``utils``) and tiny
convention-following environments the algorithm's tests learn on (``envs``). Nothing here knows the
pursuit-evasion application (:mod:`sb3_maddpg.application`) or imports the algorithm."""

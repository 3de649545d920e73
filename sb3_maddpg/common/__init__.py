"""Shared pieces. For the algorithm: replay buffers (``buffers``), exploration noise (``noise``), stacked torch
layers (``torch_layers``), space helpers (``utils``) and tiny convention-following test environments (``envs``).
For the pursuit-evasion application (issue 15 moves it into its own package): run configs (``run_config``),
training runs (``training``), evaluation, recording, plotting and the pursuer policies (``policies``)."""

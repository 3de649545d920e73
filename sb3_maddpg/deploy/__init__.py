"""Hardware deployment: tracking, robot drivers, simulated fleet, control loop. Training never imports it."""

# Fleet configuration for `sb3-maddpg deploy MODEL --fleet deploy/fleet.example.yaml [--simulated]`.
# Every key is optional except `robots`; the values below are the defaults unless marked "example".
# This lab (example): a 1 m-radius arena under a 1080p camera (70 deg horizontal field of view) mounted
# 2.9 m above the floor, 50 mm tags: 24 px at the arena's edge (the loader refuses < camera.min_tag_pixels).
# Reference: docs/hardware.md ("Fleet YAML reference"). Units: metres, seconds, mm/s for treads.

arena:
  radius: 1.0            # example (default 2.0): physical arena radius, m (the 70 m simulated arena is scaled to it)
  centre: [0.0, 0.0]     # arena centre in the tracking frame of the floor calibration, m

scenario:
  condition: 1           # Table 3 condition (1, 2, 3): sets the evader's speed and turn-rate ratio
  observation: paper  # observation the policy was trained on: paper (eq. 13) | standard | body
  evader: voronoi        # scripted evader driving a `scripted` evader robot (voronoi, area_gradient, flee, static)
  max_steps: 2500        # episode limit in simulator steps (real limit = max_steps x control period)

robots:                  # example: 3 pursuers (agent i = i-th pursuer) and one evader
  - {name: pursuer0, serial: "00a10001", ip: 192.168.1.41, tag_id: 1, role: pursuer}
  - {name: pursuer1, serial: "00a10002", ip: 192.168.1.42, tag_id: 2, role: pursuer}
  - {name: pursuer2, serial: "00a10003", ip: 192.168.1.43, tag_id: 3, role: pursuer}
  - {name: evader, serial: "00a10004", ip: 192.168.1.44, tag_id: 0, role: evader, evader_mode: scripted}
  # An evader that is only tracked (moved by hand or by another program) needs no serial:
  # - {name: evader, tag_id: 0, role: evader, evader_mode: tracked}

camera:
  source: 0              # OpenCV VideoCapture index, or a URL / device path (example: rtsp://cam.local/stream)
  calibration: calibration.json  # example: floor calibration (python -m sb3_maddpg.deploy.calibration), relative to this YAML
  tag_size: 0.05         # example (default 0.04): edge of the robots' tags' black square, m
  tag_height: 0.07       # height of the tag plane above the floor, m (top of a Vector)
  fps: 30                # frame rate requested from the camera, Hz (the unit of safety.stale_frames)
  decimate: 1.5          # detector quad decimation: 1.5 finds 22 px tags, 2.0 is faster but needs ~30 px
  exposure: null         # null = auto exposure; a number = manual, in the driver's units (V4L2: 100 us steps)
  focus: null            # null = autofocus; a number = focus locked there (driver's units)
  min_tag_pixels: 22     # refuse to load when a tag at the arena's edge is smaller, px
  model:                 # example: the camera before calibration, for the tag-size check (null = none)
    resolution: [1920, 1080]  # px, the resolution it will stream
    horizontal_fov: 70        # degrees, from the data sheet
    height: 2.9               # m, lens above the floor, looking straight down at the arena centre

drive:
  track_width: 46.0      # mm (Vector)
  tread_limit: 220.0     # mm/s (Vector)
  max_turn_rate: 5.236   # rad/s (Vector firmware cap, 300 deg/s)

speeds:
  pursuer: auto          # pursuers' constant speed, m/s; auto = fastest with no tread saturation at full turn
  margin: 0.9            # fraction of the tread limit that `auto` may use

control:
  rate: auto             # control ticks per second; auto = 1 / (simulator step x time scale)
  command_timeout: auto  # cap on each tread command's deadline, s; auto = the rest of the control period
  connect_timeout: 15.0  # deadline of connecting to every robot, s
  first_pose_timeout: 5.0  # every robot must be seen within this before an episode starts, s

safety:
  stale_frames: 3        # stop when a robot's tag is missing from this many consecutive frames
  max_pose_age: 0.3      # ... or when its newest pose is older than this, s
  stale_abort_after: 2.0 # abort the episode when poses stay stale this long, s
  geofence_margin: 0.1   # never predicted closer than this to the arena edge within one period, m
  geofence_mode: pivot   # pivot (stop moving forward, keep turning) | stop (stop the robot)
  min_battery_volts: 3.6 # stop below this battery voltage, V
  max_tick_overrun: 0.25 # a tick may start, and end past its period, this fraction of a period late

vector:
  control_level: default # default (robot's own safety reactions win) | override
  stop_timeout: 0.5      # s
  close_timeout: 3.0     # s
  battery_period: 30.0   # s between battery reads
  battery_timeout: 2.0   # s
  state_timeout: 2.0     # link lost after this long without a robot-state event, s
  wheel_accel: 0.0       # mm/s^2 sent with every wheel command (0 = firmware default)

simulation:              # the simulated fleet of --simulated (preset: realistic | ideal, then overrides)
  preset: realistic
  seed: 0
  camera_fps: 30.0
  position_noise: 0.002  # m
  yaw_noise: 0.01745     # rad (1 degree)
  tracking_latency: 0.08 # s, capture to delivery
  latency_jitter: 0.02   # s, uniform extra
  drop_rate: 0.02        # whole frames lost
  miss_rate: 0.02        # one tag missed in a frame
  command_latency: 0.03  # s, send to wheels
  wheel_slip: 0.15       # fraction of the turn rate lost to tread slip
  speed_error: 0.03      # std of each robot's tread speed gain
  battery_volts: 4.1
  battery_drain: 0.0     # V per second of driving
  battery_low_volts: 3.6
  wall_radius: null      # m; null = no wall (robots can leave: the geofence must stop them)

# pickcell cell configuration (pickcell 0.1.0).
# Every key is optional; a missing key keeps the default shown here.
# Lengths in mm, angles in degrees, times as named. Written by
# 'pickcell config --print-defaults'.

acquisition:
  # camera IPv4 address; opened directly, never by broadcast
  address: "127.0.0.1"
  # expected serial number; empty accepts any camera
  serial: ""
  # columns per profile, 0 = full sensor width ([0, 16384] columns)
  roi_width: 0
  # first sensor column of the ROI ([0, 16383] columns)
  roi_offset: 0
  # profiles per GigE Vision frame ([1, 16384] profiles)
  profiles_per_block: 512
  # profiles of one scan ([1, 1000000] profiles)
  profiles_per_scan: 2048
  # profile rate ([1, 200000] Hz)
  profile_rate_hz: 5000
  # exposure time per profile ([1, 100000] us)
  exposure_us: 100
  # software: one scan per trigger; free: free-running (software | free)
  trigger: software
  # GVSP packet size ([576, 65000] bytes)
  packet_size: 8192
  # wait for one block before a timeout ([10, 60000] ms)
  block_timeout_ms: 500
  # consecutive timeouts before the camera is lost ([1, 100])
  max_timeouts: 3

plate:
  # zmax: paper's z_max threshold; plane: robust fitted plane (zmax | plane)
  method: plane
  # height above the plate model still counted as plate ([0, 100] mm)
  margin_mm: 0.5
  # plane fit: largest residual of an inlier ([0.001, 10] mm)
  inlier_mm: 0.29999999999999999

filter:
  # run the statistical filter (true | false)
  enabled: true
  # n nearest neighbours for the mean distance ([1, 200] points)
  neighbours: 20
  # keep points with d_mean <= mu + alpha * sigma ([0, 100])
  alpha: 0.050000000000000003
  # bins of the d_mean histogram ([8, 65536])
  histogram_bins: 256

clustering:
  # d_ThE: points closer than this join one cluster ([0.001, 1000] mm)
  distance_mm: 1
  # clusters with fewer points are noise ([1, 100000000] points)
  min_points: 200
  # g-RBNN: weight of x in the distance ([0.001, 1000])
  scale_x: 1
  # g-RBNN: weight of y in the distance ([0.001, 1000])
  scale_y: 1
  # g-RBNN: weight of z in the distance ([0.001, 1000])
  scale_z: 1

selection:
  # remove clusters that lie under another cluster (true | false)
  enabled: true
  # points each cluster needs in the overlap region to be compared ([1, 1000000] points)
  min_overlap_points: 1

matching:
  # OF a template needs to be a candidate ([0, 100] %)
  min_overlap_percent: 70
  # EF above this never gives a pick ([0, 100] mm)
  max_error_mm: 1
  # worker threads, 0 = all cores ([0, 256])
  threads: 0
  # order of the picks (highest | best)
  pick_order: highest

robot:
  # address the cell server listens on
  listen_address: "127.0.0.1"
  # TCP port of the cell server ([1, 65535])
  port: 5020
  # rotation convention: xyz_deg / zyx_deg Euler angles, quaternion, rotvec (xyz_deg | zyx_deg | quaternion | rotvec)
  rotation: zyx_deg
  # json or csv replies by default (json | csv)
  reply_format: json
  # world -> robot base, row-major 4x4, mm (16 numbers)
  T_robot_world: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]

outputs:
  # result folder of a cycle (--out overrides it)
  dir: "pickcell-out"
  # write overlay.png (true | false)
  overlay_png: true
  # write clusters.ply (true | false)
  clusters_ply: true
  # write the disparity map of every match (true | false)
  disparity_maps: true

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
  # tries per scan; a scan with a lost or incomplete block is re-requested ([1, 10])
  scan_attempts: 2
  # stream buffers of one block each ([2, 1024])
  stream_buffers: 16
  # fixed stream socket buffer ([65536, 1073741824] bytes)
  socket_buffer_bytes: 4194304
  # encoder: y from per-profile encoder counts; constant: speed x time (encoder | constant)
  y_source: encoder
  # encoder resolution, 0 = the camera's EncoderResolution ([-1000, 1000] mm/count)
  encoder_resolution_mm: 0
  # stage speed for y_source: constant ([-10000, 10000] mm/s)
  stage_speed_mm_s: 100
  # y shift added to the camera's stage origin ([-100000, 100000] mm)
  y_offset_mm: 0
  # per-column z offsets (mm, one line per sensor column); empty = none
  column_correction_file: ""

plate:
  # zmax: paper's z_max threshold; plane: robust fitted plane (zmax | plane)
  method: plane
  # height above the plate model still counted as plate ([0, 100] mm)
  margin_mm: 0.5
  # plane fit: largest residual of an inlier ([0.001, 10] mm)
  inlier_mm: 0.29999999999999999
  # plane fit: RANSAC hypotheses ([1, 100000])
  ransac_iterations: 200
  # plane fit: seed of the RANSAC sampler (runs are reproducible) ([0, 2147483647])
  seed: 1
  # plane fit: the fit fails if fewer valid cells than this share are inliers ([0, 1])
  min_inlier_ratio: 0.5

filter:
  # run the statistical filter (true | false)
  enabled: true
  # n nearest neighbours for the mean distance ([1, 200] points)
  neighbours: 20
  # keep points with d_mean <= mu + alpha * sigma ([0, 100])
  alpha: 2
  # bins of the d_mean histogram ([8, 65536])
  histogram_bins: 1024
  # mu of the d_mean histogram: peak (mode) or min (lowest d_mean) (peak | min)
  mu: peak
  # points without n neighbours within this distance are isolated and removed ([0.001, 1000] mm)
  max_search_mm: 5
  # worker threads, 0 = all cores ([0, 256])
  threads: 0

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
  # the lower cluster is occluded only if its mean z in the overlap is lower by more ([0, 1000] mm)
  min_height_mm: 0.5
  # cells added on every side of the box overlap before comparing heights (0 = paper; > 0 also catches a part lying wholly inside another's box) ([0, 1000] cells)
  overlap_margin: 3
  # compare only clusters that touch, directly or across at most this many no-data or unclustered cells (0 = paper: every box overlap) ([0, 255] cells)
  max_contact_gap_cells: 255

restoration:
  # give selected clusters back their unfiltered cells (true | false)
  enabled: true
  # growth steps from the filtered cluster, one ring of grid neighbours each ([1, 100000] steps)
  max_steps: 50
  # cluster the object cells no cluster regained (steep faces the filter removed) into clusters of their own (true | false)
  cluster_unclaimed: false

convexity:
  # split clusters along concave creases (touching parts) (true | false)
  enabled: false
  # a concave edge cuts only if its normals differ by more than this ([0, 90] deg)
  max_angle_deg: 15
  # normals from the cells this far on either side (larger = smoother) ([1, 20] cells)
  normal_step: 2

matching:
  # OF a template needs to be a candidate ([0, 100] %)
  min_overlap_percent: 70
  # scene surfaces this close to the aligned template count as the cluster's (0 = off) ([0, 10] mm)
  join_tolerance_mm: 0.29999999999999999
  # a template cell this far below most of its neighbours is a hidden point, filled from them (0 = off) ([0, 100] mm)
  hidden_step_mm: 1
  # EF above this never gives a pick ([0, 100] mm)
  max_error_mm: 1
  # candidates within this EF of the lowest are a tie, broken by the higher OF (0 = the paper's rule) ([0, 10] mm)
  ef_tie_mm: 0.02
  # another part's candidate within this OF of the winner leaves the cluster unassigned; one above the winner's by more is the winner (0 = off) ([0, 100] %)
  ambiguity_margin_percent: 5
  # templates of the winner's part fitting as well must agree on the model origin within this, or no pick (0 = off) ([0, 100] mm)
  pose_consensus_mm: 0.5
  # worker threads, 0 = all cores ([0, 256])
  threads: 0
  # order of the picks (highest | best)
  pick_order: highest
  # a surface this much above the aligned template covers it ([0, 100] mm)
  cover_margin_mm: 0.5
  # covered cells of the aligned template above which a cluster is not picked ([0, 1000000] cells)
  max_covered_cells: 2
  # an aligned template the sensor saw through in more of its footprint is no candidate ([0, 100] %)
  max_seen_through_percent: 2
  # a winner whose cluster goes on past its outline at its height in more of the ring around it is not the part (100 = off) ([0, 100] %)
  max_continued_percent: 15
  # a part the sensor saw nothing of in more of its aligned footprint may be covered: no pick ([0, 100] %)
  max_unseen_percent: 20
  # which picks need no higher surface within clearance_cells of their outline: all, only the joined and reviewed ones (overruled), or all for a surface no other identified part's model holds (unidentified) (all | overruled | unidentified)
  crowding_check: unidentified
  # crowding_check unidentified: no pick within this many cells of a higher identified model ([0, 10] cells)
  crowding_model_reach_cells: 1
  # which picks need no unseen cell in a shadow reaching a higher surface: all, only the joined and reviewed ones (overruled), or those and every other pick for a surface no identified part holds (unidentified) (all | overruled | unidentified)
  dark_contact_check: unidentified
  # no pick under another identified part's aligned model (more than max_covered_cells cells) (true | false)
  model_cover_check: true
  # an unseen cell of a pick within this many cells of a higher identified model counts as under it (0 = off) ([0, 10] cells)
  model_cover_unseen_reach_cells: 2
  # clusters this close to the scan's edge are not picked (0 = off) ([0, 10000] cells)
  edge_margin_cells: 2
  # match each cluster together with the clusters only it lies over, as one part if its template explains every piece, picked only in the clear (true | false)
  join_fragments: true
  # share of each piece the joined match must explain (within cover_margin_mm) ([0, 100] %)
  fragment_explained_percent: 90
  # match an unidentified cluster together with each unidentified cluster it touches, as one part if its template explains both, picked only in the clear (true | false)
  join_neighbours: true
  # clusters this many cells of no cluster apart still touch (join_neighbours) ([0, 1000] cells)
  neighbour_gap_cells: 170
  # also match the clusters segmentation judged occluded; pick one only if its aligned silhouette is in the clear (true | false)
  review_occluded: true
  # a joined or reviewed part is picked only if no surface higher than its outline lies this close to it ([0, 100] cells)
  clearance_cells: 3
  # a joined or reviewed part is picked only if at most this share of its aligned footprint and silhouette is unseen ([0, 100] %)
  clear_max_unseen_percent: 5
  # a joined or reviewed part is picked only if no unseen cell of it lies in a dark region reaching a higher surface within this distance ([0, 10000] cells)
  clear_shadow_reach_cells: 170
  # the dark-region test of a joined match: the clear rule's (clear), or, with dark_contact_check unidentified, every other pick's (unidentified) (clear | unidentified)
  joined_dark_contact: unidentified
  # the dark-region test of a reviewed match: the clear rule's (clear), or, with dark_contact_check unidentified, every other pick's (unidentified) (clear | unidentified)
  reviewed_dark_contact: unidentified
  # the camera's angle to the laser plane, for the shadows a part casts on itself (0 = not modelled) ([0, 89] deg)
  shadow_camera_angle_deg: 45
  # the side of the laser plane the camera looks down from (+y | -y)
  shadow_camera_side: +y
  # x of the laser fan's origin ([-1e+06, 1e+06] mm)
  shadow_laser_x_mm: 96
  # height of the laser fan's origin (0 = laser shadows not modelled) ([0, 1e+06] mm)
  shadow_laser_height_mm: 300
  # yaw_sweep: parts on the plate (rotation about z); principal_axes: any 3D rotation (yaw_sweep | principal_axes)
  coarse_method: yaw_sweep
  # spacing of the yaw hypotheses ([1, 90] deg)
  yaw_step_deg: 15
  # hypotheses refined by a short ICP ([1, 64])
  coarse_candidates: 3
  # template points scoring each hypothesis ([16, 100000] points)
  coarse_points: 256
  # template points of the short ICP per candidate ([16, 100000] points)
  coarse_icp_points: 300
  # rounds of the short ICP ([1, 100])
  coarse_icp_iterations: 6
  # skip the fine ICP if the coarse OF is this far below the threshold ([0, 100] %)
  coarse_reject_margin_percent: 15
  # template points used by the fine ICP ([16, 1000000] points)
  fine_points: 1500
  # share of the fine points taken on the template's footprint boundary ([0, 1])
  fine_boundary_fraction: 0.25
  # hold the boundary points to the cluster's outline (signed outline distance) (true | false)
  fine_outline: true
  # association + solve rounds ([1, 1000])
  icp_max_iterations: 20
  # fine ICP rounds after which a pair that cannot become a candidate stops (0 = never) ([0, 1000])
  fine_check_round: 6
  # at the check, OF this far below the threshold stops the pair ([0, 100] %)
  fine_check_overlap_margin_percent: 10
  # at the check, EF this much (plus ef_tie_mm) above that of the cluster's closest-area template, if a candidate, stops the pair (0 = off) ([0, 100] mm)
  fine_check_ef_margin_mm: 0.29999999999999999
  # at the check, EF above this many times max_error_mm stops the pair ([1, 1000])
  fine_check_error_factor: 2
  # correspondence gate of the first ICP round ([0.01, 1000] mm)
  icp_distance_start_mm: 4
  # floor of the correspondence gate ([0.001, 1000] mm)
  icp_distance_end_mm: 0.5
  # gate factor per ICP round ([0.1, 1])
  icp_distance_shrink: 0.69999999999999996
  # converged when the translation update is below this ([0, 1] mm)
  icp_translation_tol_mm: 0.002
  # converged when the rotation update is below this ([0, 1] deg)
  icp_rotation_tol_deg: 0.0050000000000000001
  # cluster normals from neighbours this many cells away ([1, 10] cells)
  normal_span_cells: 2
  # cluster window margin around its cells ([0, 1000] mm)
  crop_margin_mm: 5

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

calibration:
  # calibration.yaml of pickcell calibrate sensor|robot (relative to cell.yaml); empty = none
  file: ""

outputs:
  # result folder of a cycle (--out overrides it)
  dir: "pickcell-out"
  # write overlay.png (true | false)
  overlay_png: true
  # write clusters.ply (true | false)
  clusters_ply: true
  # write the disparity map of every match (true | false)
  disparity_maps: true

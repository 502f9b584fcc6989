command: ground-train
output: data/models/airborne.model
name: airborne
trained_on: ../shared/data/isprs_filter_test/samp11-utm.pcd ../shared/data/isprs_filter_test/samp21-utm.pcd ../shared/data/isprs_filter_test/samp31-utm.pcd ../shared/data/isprs_filter_test/samp41-utm.pcd ../shared/data/isprs_filter_test/samp51-utm.pcd ../shared/data/isprs_filter_test/samp61-utm.pcd ../shared/data/isprs_filter_test/samp71-utm.pcd ../shared/data/lidr_topography/Topography_converted.pcd
C: 100
folds: 0
max_samples: 5000
column_size: 1
voxel_size: 1
pyramid_levels: 20
ray_model: vertical
sensor_origin: [0, 0, 0]
rays_to_all_points: false
features: [f1, f2, f5, f6, f7]
ground_above: 0.5
ground_above_slope: 0.5
ground_below: 10
hull_max_dist: 50
decision_threshold: -1e+30
seed_radius: 0
seed_max_slope: 30
seed_tolerance: 0.25
low_outlier_radius: 3
low_outlier_depth: 1
densify_cell: 20
densify_max_dist: 1
densify_max_angle: 35
smrf_window: 18
smrf_slope: 0.15
structure_low: 0.3
structure_high: 2
structure_ground_above: 100
ray_max_length: 120

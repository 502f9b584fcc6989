# Ground labels for every KITTI odometry 00 scan of ../shared/data (9 scans), with the shipped
# vehicle model, then each scored against the predicted labels where they exist (ground-eval in
# the README's KITTI setting is a separate stage because only 4 scans have labels).
#   build/bin/terramap run data/pipelines/kitti_ground_batch.yaml --jobs 2
#   build/bin/terramap run data/pipelines/kitti_ground_batch.yaml --shard 2/3   # a third of the scans
terramap_pipeline: 1
items:
  scan: ../../../shared/data/kitti_odometry_00/velodyne/*.bin
output_dir: out/kitti_ground_batch
stages:
  - ground:
      input: "{scan}"
      output: "{stem}.label"
      model: vehicle

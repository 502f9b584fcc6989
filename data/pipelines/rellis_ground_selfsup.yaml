# The README's RELLIS-3D result end to end: ground labels and TIN of the shipped scan, the
# self-supervised camera classifier, and its mask scored against the pixel labels.
#   build/bin/terramap run data/pipelines/rellis_ground_selfsup.yaml
terramap_pipeline: 1
items:
  scan: ../scans/rellis3d_000104.bin
vars:
  image: ../images/{stem}.jpg
  calib: ../calib/{stem}.yaml
  truth_points: ../scans/{stem}.label
  truth_pixels: ../images/{stem}_labels.png
output_dir: out/rellis_ground_selfsup
stages:
  - ground:
      input: "{scan}"
      output: "{stem}.pcd"
      tin: "{stem}_tin.ply"
      model: vehicle
  - ground-eval:
      pred: "{stem}.pcd"
      truth: "{truth_points}"
      scan: "{scan}"
      ground_classes: 1,3,10,23,31,33
      ignore_classes: 0
  - selfsup:
      scan: "{scan}"
      image: "{image}"
      calib: "{calib}"
      output_dir: selfsup
  - visual-eval:
      mask: selfsup/mask.png
      truth: "{truth_pixels}"
      ground_classes: 1,3,10,23,31,33
      ignore_classes: 0,7

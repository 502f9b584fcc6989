terramap_pipeline: 1
items:
  scan: "*.yaml"
output_dir: out
stages:
  - ground:
      input: "{scan}"
      output: "labels/{stem}.label"
      model: vehicle
  - ground-eval:
      pred: "labels/{stem}.label"
      truth: "{scan}"

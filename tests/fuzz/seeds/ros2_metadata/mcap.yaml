rosbag2_bagfile_information:
  version: 4
  storage_identifier: mcap
  duration:
    nanoseconds: 800000000
  starting_time:
    nanoseconds_since_epoch: 1700000000020000000
  message_count: 0
  topics_with_message_count: []
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - "bag_0.mcap"

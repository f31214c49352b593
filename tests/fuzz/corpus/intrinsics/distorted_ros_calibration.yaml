image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  cols: 3
  data: [615.25, 0, 321.75, 0, 614.5, 238.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.12, -0.25, 0.0015, -0.0008, 0.09]

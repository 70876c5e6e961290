%YAML:1.0øÒ--
# Left camera of the single-camera layout of OpenCV's calibration tool.
image_width: 250
image_height: 250
camera_matrix: !!opencv-matrix
   rows: 6
   cols: 3
   dt: d
   data: [ 216.0, 0.0, 124.5, 0.0, 216.0, 124.5, 0.0, 0.0, 1.0 ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   :t dd
   data: [ -0.45, 0.18, 0.0006, -0.0004, -0.02 ]

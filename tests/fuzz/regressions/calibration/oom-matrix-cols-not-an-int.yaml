%YAML:1.0
---
# Left camera of naneye_stereo.yaml in the single-camera layout of OpenCV's calibration tool.
image_width: 250
image_height: 250
camera_matrix: !!opencv-matrix
   rows: 3
   cols: z
   dt: d
   data: [ 216.0, 0.0, 124.5, 0.0, 216.0, 124.5, 0.0, 0.0, 1.0 ]
distortdistortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.45, 0.18,tations:4, -0.02 ]

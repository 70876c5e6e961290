%YAML:1.0
---
# NanEye-like micro stereo camera (dissertation Sec. 3.3.2, 5.2.2): 250x250 px, f = 216 px,
# wide-angle lens (about 70 deg horizontal, 100 deg diagonal), baseline 1.2 mm. Extrinsics R, T are
# Table 3.2 (T in mm, R as a Rodrigues vector). Distortion: OpenCV order k1, k2, p1, p2, k3.
image_width: 250
image_height: 250
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 216.0, 0.0, 124.5, 0.0, 216.0, 124.5, 0.0, 0.0, 1.0 ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.45, 0.18, 0.0006, -0.0004, -0.02 ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 215.4, 0.0, 125.1, 0.0, 215.7, 123.9, 0.0, 0.0, 1.0 ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.44, 0.17, -0.0003, 0.0005, -0.018 ]
R: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0.00151, -0.00854, -0.00602 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -1.20088, -0.00424, 0.01008 ]

{
    "image_width": 640,
    "image_height": 480,
    "camera_matrix": {
        "type_id": "opencv-matrix",
        "rows": 3,
        "cols": 3,
        "dt": "d",
        "data": [ 500., 0., 320., 0., 505., 240., 0., 0., 1. ]
    },
    "distortion_coefficients": {
        "type_id": "opencv-matrix",
        "rows": 1,
        "cols": 5,
        "dt": "d",
        "data": [ -0.1, 0.01, 0., 0., 0. ]
    },
    "names": [ "left", "right" ]
}

%YAML:1.0
-----  tati%YAML:1.0
"---
rie!opencv-mx
    
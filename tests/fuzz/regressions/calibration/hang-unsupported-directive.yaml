%cccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc{
   cccccccccccccccccccccYAML:1.0
---
# NanEye-lik50 px, f = 216 px,
# wide-angle len (a%YAML:1.0
--ybo,  70 deg hmrizocccccc
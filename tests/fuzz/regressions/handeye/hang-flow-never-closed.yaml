 cv-icvta:v2 [cx-
x
  
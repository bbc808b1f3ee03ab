Header header
float32 m
float32 b

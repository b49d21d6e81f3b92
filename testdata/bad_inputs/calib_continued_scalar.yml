%YAML:1.0
---
   co: d
 1 
   -02
peers: 
 0
Create "m" "mesh"
SetAttribute "m" "P" "point" 1 [0 0 0 1 1 1]
SetAttribute "m" "nvertices" "int" 4 [3 3] "nholes" "int" 1 0
Connect "m" "" ".root" "objects"

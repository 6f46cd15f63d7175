Create "m" "mesh"
SetAttribute "m" "P" "point" 4 [0 0 0 1 0 0
1 1
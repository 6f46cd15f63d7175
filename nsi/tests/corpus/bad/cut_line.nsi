Create "m" "mesh"
SetAttribute "m" "P" "point" 2 [0 0 0 1
Connect "m" "" ".root" "objects"

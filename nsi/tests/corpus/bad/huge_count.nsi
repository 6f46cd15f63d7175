Create "m" "mesh"
SetAttribute "m" "P" "point" 2000000000 [1 2 3] "n" "int" 2000000000 [1 2 3]
Connect "m" "" ".root" "objects"

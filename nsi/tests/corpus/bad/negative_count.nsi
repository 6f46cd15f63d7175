Create "a" "mesh"
SetAttribute "a" "x" "int" -3 [1 2 3] "y" "int" 1 [1]

Create "a" "mesh"
Frobnicate "a" "x" "int" 1 [1]
SetAttribute "a" "x" "int" 1 2

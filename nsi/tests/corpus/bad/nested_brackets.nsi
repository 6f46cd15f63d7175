Create "a" "mesh"
SetAttribute "a" "v" "int" 2 [[1] [2]]
SetAttribute "a" "w" "int" 1 [3]
SetAttribute "a" "s" "string" 1 [["x"]] "t" "int" 1 4

Create "a" "mesh"
SetAttribute "a" "v" "int" 3 [1 2.5 3] "w" "int" 2 [1 99999999999] "k" "int" 1 [7]
SetAttribute "a" "z" "int64" 1 [0x10]
End

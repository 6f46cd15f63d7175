Create 5 "mesh"
Create "a" "mesh"
SetAttribute "a" "s" "string" 2 ["x" 5] "k" "int" 1 1
SetAttribute "a" "u" "string" 1 5
DeleteAttribute "a" 7
End

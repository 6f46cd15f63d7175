Create "a" "shader"
SetAttribute "a" "q" "quaternion" 1 [0 0 0 1] "k" "float" 1 0.5
SetAttribute "a" "e" "int[x]" 1 [1]
End

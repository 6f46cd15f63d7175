Create "m" "mesh"
SetAttribute "m" "s" "string" 1 "half a str
Create "m" "mesh"
Connect "m" "" ".root"
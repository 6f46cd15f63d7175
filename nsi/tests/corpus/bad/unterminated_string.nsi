Create "a" "mesh"
SetAttribute "a" "name" "string" 1 "no closing quote
End
RenderControl

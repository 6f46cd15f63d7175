# cubes.nsi: two instances of one cube mesh on a floor, lit by an emissive quad, seen by a
# perspective camera that writes a half-float EXR.
#
#   nodal check examples/scenes/cubes.nsi
#   nodal render examples/scenes/cubes.nsi
#
# File names are relative to the working directory (run from the repository root). The
# shaders are compiled from examples/shaders/*.osl with oslc (OSL 1.14): `oslc matte.osl`
# writes matte.oso next to it.
#
# Conventions (NSI manual): y is up, cameras look down -Z; matrices are 16 doubles, row by
# row, with the translation in the last row (elements 12, 13, 14).

# --- Settings ----------------------------------------------------------------------------

SetAttribute ".global"
  "numberofthreads" "int" 1 0
  "bucketorder" "string" 1 "spiral"
  "maximumraydepth.diffuse" "int" 1 2

# --- Geometry ----------------------------------------------------------------------------

# A unit cube centred on the origin: 8 shared corners, 6 quads through P.indices, each
# counter-clockwise seen from outside (clockwisewinding 0).
Create "cube" "mesh"
SetAttribute "cube"
  "nvertices" "int" 6 [ 4 4 4 4 4 4 ]
  "P" "point" 8 [
    -0.5 -0.5 -0.5   0.5 -0.5 -0.5   0.5 0.5 -0.5   -0.5 0.5 -0.5
    -0.5 -0.5  0.5   0.5 -0.5  0.5   0.5 0.5  0.5   -0.5 0.5  0.5 ]
  "P.indices" "int" 24 [
    0 3 2 1    # -z
    4 5 6 7    # +z
    0 1 5 4    # -y
    3 7 6 2    # +y
    0 4 7 3    # -x
    1 2 6 5 ]  # +x

# The first instance: turned 30 degrees about y, resting on the floor.
Create "cube1_xform" "transform"
SetAttribute "cube1_xform"
  "transformationmatrix" "doublematrix" 1 [
    0.866025 0 -0.5 0
    0 1 0 0
    0.5 0 0.866025 0
    -0.8 0.5 0 1 ]
Connect "cube" "" "cube1_xform" "objects"
Connect "cube1_xform" "" ".root" "objects"

# The second instance of the same mesh: scaled by 0.7, turned -20 degrees about y.
Create "cube2_xform" "transform"
SetAttribute "cube2_xform"
  "transformationmatrix" "doublematrix" 1 [
    0.657785 0 0.239414 0
    0 0.7 0 0
    -0.239414 0 0.657785 0
    0.9 0.35 0.4 1 ]
Connect "cube" "" "cube2_xform" "objects"
Connect "cube2_xform" "" ".root" "objects"

# A 6 x 6 floor in the y = 0 plane, facing +y.
Create "floor" "mesh"
SetAttribute "floor"
  "nvertices" "int" 1 4
  "P" "point" 4 [ -3 0 -3   -3 0 3   3 0 3   3 0 -3 ]
Connect "floor" "" ".root" "objects"

# The light: a 1 x 1 quad facing -y, three units above the floor. NSI has no light nodes;
# any geometry whose surface shader emits is a light.
Create "light" "mesh"
SetAttribute "light"
  "nvertices" "int" 1 4
  "P" "point" 4 [ -0.5 0 -0.5   0.5 0 -0.5   0.5 0 0.5   -0.5 0 0.5 ]
Create "light_xform" "transform"
SetAttribute "light_xform"
  "transformationmatrix" "doublematrix" 1 [
    1 0 0 0
    0 1 0 0
    0 0 1 0
    0.5 3 1 1 ]
Connect "light" "" "light_xform" "objects"
Connect "light_xform" "" ".root" "objects"

# --- Materials ---------------------------------------------------------------------------

Create "grey_matte" "shader"
SetAttribute "grey_matte"
  "shaderfilename" "string" 1 "examples/shaders/matte.oso"
  "Cd" "color" 1 [ 0.7 0.7 0.7 ]

Create "blue_matte" "shader"
SetAttribute "blue_matte"
  "shaderfilename" "string" 1 "examples/shaders/matte.oso"
  "Cd" "color" 1 [ 0.1 0.3 0.8 ]

Create "warm_emitter" "shader"
SetAttribute "warm_emitter"
  "shaderfilename" "string" 1 "examples/shaders/emitter.oso"
  "power" "float" 1 40
  "Cs" "color" 1 [ 1 0.95 0.85 ]

# Grey everywhere by default: attributes on .root are inherited by every path.
Create "default_attributes" "attributes"
Connect "grey_matte" "Ci" "default_attributes" "surfaceshader"
Connect "default_attributes" "" ".root" "geometryattributes"

# Only the second instance is blue: its transform is closer to the geometry than .root,
# so its attributes win at equal priority.
Create "cube2_attributes" "attributes"
Connect "blue_matte" "Ci" "cube2_attributes" "surfaceshader"
Connect "cube2_attributes" "" "cube2_xform" "geometryattributes"

# The light's own attributes sit on the mesh itself, the closest place of all.
Create "light_attributes" "attributes"
SetAttribute "light_attributes"
  "visibility.camera" "int" 1 0
Connect "warm_emitter" "Ci" "light_attributes" "surfaceshader"
Connect "light_attributes" "" "light" "geometryattributes"

# --- Camera and output -------------------------------------------------------------------

# Five units back and 1.6 up, tilted 15 degrees down towards the cubes.
Create "camera_xform" "transform"
SetAttribute "camera_xform"
  "transformationmatrix" "doublematrix" 1 [
    1 0 0 0
    0 0.965926 -0.258819 0
    0 0.258819 0.965926 0
    0 1.6 5 1 ]
Connect "camera_xform" "" ".root" "objects"

Create "camera" "perspectivecamera"
SetAttribute "camera"
  "fov" "float" 1 40
  "clippingrange" "double" 2 [ 0.1 100 ]
Connect "camera" "" "camera_xform" "objects"

Create "screen" "screen"
SetAttribute "screen"
  "resolution" "int[2]" 1 [ 640 360 ]
  "oversampling" "int" 1 16
  "pixelaspectratio" "float" 1 1
Connect "screen" "" "camera" "screens"

# The beauty pass: the shaded colour Ci with alpha, as half floats.
Create "beauty" "outputlayer"
SetAttribute "beauty"
  "variablename" "string" 1 "Ci"
  "variablesource" "string" 1 "shader"
  "layername" "string" 1 "beauty"
  "layertype" "string" 1 "color"
  "scalarformat" "string" 1 "half"
  "withalpha" "int" 1 1
  "filter" "string" 1 "blackman-harris"
  "filterwidth" "double" 1 3
  "sortkey" "int" 1 0
Connect "beauty" "" "screen" "outputlayers"

# Built-in layers that need no shading: the world-space normal and the camera depth.
Create "normals" "outputlayer"
SetAttribute "normals"
  "variablename" "string" 1 "N.world"
  "variablesource" "string" 1 "builtin"
  "layertype" "string" 1 "vector"
  "scalarformat" "string" 1 "half"
  "sortkey" "int" 1 1
Connect "normals" "" "screen" "outputlayers"

Create "depth" "outputlayer"
SetAttribute "depth"
  "variablename" "string" 1 "z"
  "variablesource" "string" 1 "builtin"
  "layertype" "string" 1 "scalar"
  "scalarformat" "string" 1 "float"
  "filter" "string" 1 "zmin"
  "sortkey" "int" 1 2
Connect "depth" "" "screen" "outputlayers"

Create "exr_driver" "outputdriver"
SetAttribute "exr_driver"
  "drivername" "string" 1 "exr"
  "imagefilename" "string" 1 "cubes.exr"
Connect "exr_driver" "" "beauty" "outputdrivers"
Connect "exr_driver" "" "normals" "outputdrivers"
Connect "exr_driver" "" "depth" "outputdrivers"

RenderControl "action" "string" 1 "start"
RenderControl "action" "string" 1 "wait"

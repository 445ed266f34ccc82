<?xml version="1.0" encoding="utf-8"?>
<!-- A small room by hand, as Sionna RT writes scenes: 8 m x 6 m, 3 m high. The floor and the
     walls are ASCII PLY, the ceiling a unit-square OBJ scaled and lifted by its to_world. -->
<scene version="2.1.0">
  <default name="wall_thickness" value="0.12"/>
  <integrator type="path">
    <integer name="max_depth" value="12"/>
  </integrator>

  <bsdf type="itu-radio-material" id="mat-itu_concrete">
    <string name="type" value="concrete"/>
    <float name="thickness" value="0.2"/>
    <rgb name="color" value="0.54, 0.54, 0.54"/>
  </bsdf>
  <bsdf type="itu-radio-material" id="mat-itu_plasterboard">
    <string name="type" value="plasterboard"/>
    <float name="thickness" value="$wall_thickness"/>
    <float name="scattering_coefficient" value="0.2"/>
  </bsdf>
  <bsdf type="twosided" id="mat-itu_ceiling_board">
    <bsdf type="diffuse">
      <rgb value="0.8 0.8 0.8" name="reflectance"/>
    </bsdf>
  </bsdf>

  <shape type="ply" id="mesh-floor">
    <string name="filename" value="meshes/floor.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-walls">
    <string name="filename" value="meshes/walls.ply"/>
    <ref id="mat-itu_plasterboard"/>
  </shape>
  <shape type="obj" id="mesh-ceiling">
    <string name="filename" value="meshes/unit_square.obj"/>
    <transform name="to_world">
      <scale x="8" y="6"/>
      <translate value="0 0 3"/>
    </transform>
    <ref id="mat-itu_ceiling_board" name="bsdf"/>
  </shape>
</scene>

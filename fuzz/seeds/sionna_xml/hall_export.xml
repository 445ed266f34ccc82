<?xml version="1.0" encoding="utf-8"?>
<!-- A Sionna RT / Mitsuba 3 scene written by anteumbler (scene, export to Sionna). -->
<scene version="2.1.0">
  <bsdf type="itu-radio-material" id="mat-itu_concrete">
    <string name="type" value="concrete"/>
    <float name="thickness" value="0.25"/>
    <float name="scattering_coefficient" value="0.3"/>
    <float name="xpd_coefficient" value="0.1"/>
  </bsdf>
  <bsdf type="itu-radio-material" id="mat-itu_glass">
    <string name="type" value="glass"/>
    <float name="thickness" value="0.012"/>
    <float name="scattering_coefficient" value="0.1"/>
    <float name="xpd_coefficient" value="0.1"/>
  </bsdf>
  <bsdf type="itu-radio-material" id="mat-itu_concrete.pillar">
    <string name="type" value="concrete"/>
    <float name="thickness" value="0.4"/>
    <float name="scattering_coefficient" value="0.3"/>
    <float name="xpd_coefficient" value="0.1"/>
    <boolean name="anteumbler_solid" value="true"/>
  </bsdf>
  <bsdf type="itu-radio-material" id="mat-itu_wood">
    <string name="type" value="wood"/>
    <float name="thickness" value="0.03"/>
    <float name="scattering_coefficient" value="0.2"/>
    <float name="xpd_coefficient" value="0.1"/>
  </bsdf>
  <shape type="ply" id="mesh-floor">
    <string name="filename" value="meshes/0000-floor.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-ceiling">
    <string name="filename" value="meshes/0001-ceiling.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-wall_south">
    <string name="filename" value="meshes/0002-wall_south.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_south_1">
    <string name="filename" value="meshes/0003-window_south_1.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_south_2">
    <string name="filename" value="meshes/0004-window_south_2.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_south_3">
    <string name="filename" value="meshes/0005-window_south_3.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_south_4">
    <string name="filename" value="meshes/0006-window_south_4.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_south_5">
    <string name="filename" value="meshes/0007-window_south_5.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-wall_east">
    <string name="filename" value="meshes/0008-wall_east.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-wall_north">
    <string name="filename" value="meshes/0009-wall_north.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_north_1">
    <string name="filename" value="meshes/0010-window_north_1.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_north_2">
    <string name="filename" value="meshes/0011-window_north_2.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_north_3">
    <string name="filename" value="meshes/0012-window_north_3.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_north_4">
    <string name="filename" value="meshes/0013-window_north_4.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-window_north_5">
    <string name="filename" value="meshes/0014-window_north_5.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_glass" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-wall_west">
    <string name="filename" value="meshes/0015-wall_west.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-pillar_1">
    <string name="filename" value="meshes/0016-pillar_1.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete.pillar" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-pillar_2">
    <string name="filename" value="meshes/0017-pillar_2.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete.pillar" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-pillar_3">
    <string name="filename" value="meshes/0018-pillar_3.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete.pillar" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-pillar_4">
    <string name="filename" value="meshes/0019-pillar_4.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete.pillar" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-pillar_5">
    <string name="filename" value="meshes/0020-pillar_5.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete.pillar" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-pillar_6">
    <string name="filename" value="meshes/0021-pillar_6.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_concrete.pillar" name="bsdf"/>
  </shape>
  <shape type="ply" id="mesh-board">
    <string name="filename" value="meshes/0022-board.ply"/>
    <boolean name="face_normals" value="true"/>
    <ref id="mat-itu_wood" name="bsdf"/>
  </shape>
</scene>

// POV-Ray 3.7 equivalent of examples/40-raytrace/scene.json for bench/whitted_vs_povray.sh:
// the same camera, lights, primitives and materials (mapped onto POV-Ray finishes), the same
// ray-tree depth (max_depth 6 bounces = max_trace_level 7) and cutoff weight (adc_bailout).
// Right-handed like cgpipe (right -x); render at 1920x1080.
#version 3.7;
global_settings {
  assumed_gamma 1.0
  max_trace_level 7
  adc_bailout 0.002
  ambient_light rgb <0.12, 0.12, 0.12>
}
background { rgb <0.25, 0.35, 0.55> }
camera {
  perspective
  location <0, 1.6, 5.5>
  look_at <0, 0.7, 0>
  sky y
  up y
  right -x * image_width / image_height
  angle 2 * degrees(atan(tan(radians(21)) * image_width / image_height))  // fov_y 42
}
light_source { <3, 5, 4> color rgb <0.8, 0.8, 0.75> }
light_source {
  <-2.5, 4, 1> color rgb <0.6, 0.5, 0.9>
  spotlight point_at <-2.0, 3.0, 0.8> radius 25 falloff 25 tightness 4
}
plane { y, 0
  pigment { rgb <0.75, 0.72, 0.65> }
  finish { ambient 0.2 diffuse 1 reflection 0.15 }
}
sphere { <-1.3, 0.75, -0.5>, 0.75  // mirror
  pigment { rgb <0.05, 0.05, 0.05> }
  finish { ambient 0.02 diffuse 1 phong 0.9 phong_size 120 reflection 0.9 }
}
sphere { <0.2, 0.6, 0.9>, 0.6  // glass
  pigment { rgbt <1, 1, 1, 0.92> }
  finish { ambient 0 diffuse 0 phong 0.9 phong_size 200 reflection 0.06 }
  interior { ior 1.5 }
}
box { <1.0, 0, -1.2>, <1.9, 0.9, -0.3>  // red
  rotate <0, 25, 0>
  pigment { rgb <0.85, 0.15, 0.1> }
  finish { ambient 0.2 diffuse 1 phong 0.4 phong_size 30 }
}
torus { 0.45, 0.2  // gold
  translate <1.6, 0.25, 0.9>
  pigment { rgb <0.6, 0.45, 0.15> }
  finish { ambient 0.3 diffuse 1 phong 0.8 phong_size 60 reflection 0.4 }
}
cylinder { <-0.2, 0, -1.6>, <-0.2, 1.4, -1.6>, 0.35  // tinted
  pigment { rgbt <0.05, 0.1, 0.05, 0.6> }
  finish { ambient 0 diffuse 1 }
  interior { ior 1.33 }
}

<?xml version="1.0"?>
<!-- Makes the repository the ROS package `loopsim`, so that the bundled URDFs (urdf/) find their
     meshes as package://loopsim/assets/meshes/NAME.stl through their own ancestors, as ROS's
     resource retriever does (docs/robots.md, "Meshes and packages"). -->
<package format="3">
  <name>loopsim</name>
  <version>0.1.0</version>
  <description>loopsim's bundled robot meshes (assets/meshes/, written by scripts/make_assets.py)</description>
  <maintainer email="loopsim@users.noreply.github.com">loopsim</maintainer>
  <license>MIT OR Apache-2.0</license>
</package>

# The minimal whole-system description: the URDF holds the body and the arm; every other key
# takes its documented default (docs/description.md).
name: aerial_manipulator
urdf: aerial_manipulator.urdf
base_link: body
tip_link: tool

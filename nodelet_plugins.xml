<library path="lib/libomav_inspection_nodelets">
  <class name="omav_inspection/Allocator" type="omav_inspection::AllocatorNodelet" base_class_type="nodelet::Nodelet">
    <description>Tilt-rotor allocation: command/wrench to 12 rotor speeds and 6 tilt angles, within limits; publishes wrench_applied.</description>
  </class>
</library>

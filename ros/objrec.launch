<!-- objrec_ros with a camera driver that publishes under /camera
     (docs/ros.md). roslaunch ros/objrec.launch gallery:=/path/kitchen.db -->
<launch>
  <arg name="gallery" />
  <arg name="camera" default="camera" />
  <!-- true: the driver's depth is not registered to the colour camera -->
  <arg name="use_depth_camera_info" default="false" />
  <arg name="threshold" default="0.02" />
  <node pkg="objrec" type="objrec_ros" name="objrec" output="screen"
        launch-prefix="" required="true">
    <param name="gallery" value="$(arg gallery)" />
    <param name="threshold" value="$(arg threshold)" />
    <param name="top" value="5" />
    <param name="method" value="objects" />
    <param name="max_depth_m" value="2.0" />
    <param name="use_depth_camera_info" value="$(arg use_depth_camera_info)" />
    <param name="max_skew_s" value="0.02" />
    <remap from="color/image_raw" to="/$(arg camera)/color/image_raw" />
    <remap from="color/camera_info" to="/$(arg camera)/color/camera_info" />
    <remap from="depth/image_raw" to="/$(arg camera)/aligned_depth_to_color/image_raw" />
    <remap from="depth/camera_info" to="/$(arg camera)/depth/camera_info" />
    <remap from="cloud" to="/$(arg camera)/depth_registered/points" />
  </node>
</launch>

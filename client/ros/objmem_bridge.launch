<!-- objmem's ROS bridge with every parameter (client/ros/objmem_bridge.cc
     documents each), from the build folder:
       ROS_PACKAGE_PATH=build/client/ros roslaunch objmem objmem_bridge.launch server:=HOST:PORT
     An empty token, tls_ca, robot_id, fixed_frame or track_session is the
     node's default ($OBJMEM_TOKEN, plaintext, the node's name, a fixed
     camera, the node's and topic's names). -->
<launch>
  <arg name="server" default="127.0.0.1:50051"/>
  <arg name="token" default=""/>
  <arg name="tls_ca" default=""/>
  <arg name="robot_id" default=""/>
  <arg name="top_k" default="5"/>
  <arg name="deadline_ms" default="5000"/>
  <arg name="queue_size" default="2"/>
  <arg name="fixed_frame" default=""/>
  <arg name="tf_timeout_ms" default="100"/>
  <arg name="track_session" default=""/>
  <arg name="node_name" default="objmem_bridge"/>
  <node pkg="objmem" type="objmem-bridge" name="$(arg node_name)" output="screen">
    <param name="server" value="$(arg server)"/>
    <param name="token" value="$(arg token)"/>
    <param name="tls_ca" value="$(arg tls_ca)"/>
    <param name="robot_id" value="$(arg robot_id)"/>
    <param name="top_k" value="$(arg top_k)"/>
    <param name="deadline_ms" value="$(arg deadline_ms)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
    <param name="fixed_frame" value="$(arg fixed_frame)"/>
    <param name="tf_timeout_ms" value="$(arg tf_timeout_ms)"/>
    <param name="track_session" value="$(arg track_session)"/>
  </node>
</launch>

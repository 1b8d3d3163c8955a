"""The run as MCAP (run.mcap), read back with ``mcap`` + ``mcap-ros2-support``: the map over time, the path, the
poses as TF lining up with the robot's own frames."""

import numpy as np
import yaml
from conftest import ROS2_MSGS, fields, schemas_of, write_rosbags_bag
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from symnav.eval.replay import replay
from symnav.robot.bagstream import BagOptions
from symnav.sim.motion import compose
from symnav.world.rosmap import load_rosmap


def read(path) -> dict:
    topics: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, msg in reader.iter_decoded_messages(log_time_order=True):
            topics.setdefault(channel.topic, []).append((message.log_time, msg))
    return topics


def test_replay_writes_the_map_over_time_the_path_and_tf(live, tmp_path):
    result = replay(live.bag, tmp_path / "out")
    topics = read(tmp_path / "out" / "run.mcap")
    frames = result["frames"]
    grids = topics["/map"]
    assert len(grids) == -(-frames // 25) + 1  # every 25 frames and at the end
    (_, last) = grids[-1]
    cells = np.asarray(last.data, dtype=np.int8).reshape(last.info.height, last.info.width)
    assert last.header.frame_id == "map" and abs(last.info.resolution - 0.05) < 1e-7  # float32
    assert np.count_nonzero(cells >= 0) * 0.05**2 >= result["explored_m2"] - 1e-9  # explored: free or obstacle
    assert np.count_nonzero(cells == 0) > 0 and np.count_nonzero(cells == 100) > 0
    areas = [np.count_nonzero(np.asarray(g.data) >= 0) for _, g in grids]
    assert areas == sorted(areas) and areas[0] < areas[-1]  # the map grows over time
    (_, path), = topics["/symnav/path"]
    assert len(path.poses) == frames and path.header.frame_id == "map"
    end = path.poses[-1].pose.position
    assert np.allclose([end.x, end.y], result["final_pose"][:2])
    tf = topics["/tf"]
    assert len(tf) == frames
    t = {x.child_frame_id: x for x in tf[-1][1].transforms}
    assert t["odom"].header.frame_id == "map" and t["base_link"].header.frame_id == "odom"
    correction = (t["odom"].transform.translation.x, t["odom"].transform.translation.y,
                  2 * np.arctan2(t["odom"].transform.rotation.z, t["odom"].transform.rotation.w))
    odom = (t["base_link"].transform.translation.x, t["base_link"].transform.translation.y,
            2 * np.arctan2(t["base_link"].transform.rotation.z, t["base_link"].transform.rotation.w))
    assert np.allclose(compose(np.array(correction), np.array(odom)), result["final_pose"], atol=1e-9)
    (_, static), = topics["/tf_static"]
    assert static.transforms[0].child_frame_id == "camera_depth_optical_frame"
    assert [ns for ns, _ in tf] == sorted(ns for ns, _ in tf)  # the depth frames' own stamps


def test_the_map_lies_where_the_ros_map_puts_it_with_the_camera_ahead_of_the_base(live, tmp_path):
    """The agent maps in the camera's frame; /map, like map.yaml and the path, is in base_link's start pose."""
    bag = write_rosbags_bag(tmp_path / "robot", live, mount=(0.2, -0.05, 0.0))
    out = tmp_path / "out"
    replay(bag, out, bag=BagOptions(max_depth_m=6.0))
    (_, grid) = read(out / "run.mcap")["/map"][-1]
    res = 0.05
    origin = yaml.safe_load((out / "map.yaml").read_text())["origin"]
    i0 = round((grid.info.origin.position.y - origin[1]) / res)
    j0 = round((grid.info.origin.position.x - origin[0]) / res)
    free = np.asarray(grid.data, dtype=np.int8).reshape(grid.info.height, grid.info.width) == 0
    ros_free = ~load_rosmap(out / "map.yaml").obstacle[i0:i0 + grid.info.height, j0:j0 + grid.info.width]
    assert free.any() and np.array_equal(free, ros_free)


def test_the_tf_joins_the_robots_own_frames_into_one_tree(live, tmp_path):
    """The robot's bag (odometry of base_footprint; /tf_static base_footprint -> base_link -> camera_link ->
    camera_depth_optical_frame) and run.mcap opened together: every frame has one parent, the mounting is the
    robot's own."""
    bag = write_rosbags_bag(tmp_path / "robot", live, footprint_m=0.3)
    replay(bag, tmp_path / "out", bag=BagOptions(max_depth_m=6.0))
    robot = read(next(bag.glob("*.mcap")))
    result = read(tmp_path / "out" / "run.mcap")

    def links(topics, topic):
        return {(t.header.frame_id, t.child_frame_id, t.transform.translation.z) for _, m in topics.get(topic, [])
                for t in m.transforms}

    assert links(result, "/tf_static") == links(robot, "/tf_static")
    edges = links(robot, "/tf_static") | links(result, "/tf_static") | links(result, "/tf")
    parents = {}
    for parent, child, _ in edges:
        parents.setdefault(child, set()).add(parent)
    assert parents == {"odom": {"map"}, "base_footprint": {"odom"}, "base_link": {"base_footprint"},
                       "camera_link": {"base_link"}, "camera_depth_optical_frame": {"camera_link"}}


def test_the_results_message_definitions_are_ros2s_field_for_field(live, tmp_path):
    replay(live.bag, tmp_path / "out")
    written = fields(schemas_of(tmp_path / "out" / "run.mcap"))
    standard = fields(ROS2_MSGS)
    assert {"nav_msgs/msg/OccupancyGrid", "nav_msgs/msg/Path", "geometry_msgs/msg/PoseStamped"} <= set(written)
    for typename in written:
        assert written[typename] == standard[typename], typename

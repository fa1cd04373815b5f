#include "bag_log.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "msg_conversion.h"

namespace rl_slam::ros_glue {

core::CarmenLog ReadBagLog(const std::string& path, const std::string& scan_topic, const std::string& odom_frame,
                           size_t* skipped_scans) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(path + ": not a readable bag (" + e.what() + ")");
  }
  // The whole bag's tf first, so every scan can be looked up wherever its transforms lie in the file.
  rosbag::View everything(bag);
  const ros::Duration span = everything.getEndTime() - everything.getBeginTime();
  tf2::BufferCore transforms(span + ros::Duration(60.0));
  rosbag::View tf_view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static", "tf", "tf_static"}));
  for (const rosbag::MessageInstance& m : tf_view) {
    const tf2_msgs::TFMessage::ConstPtr tf = m.instantiate<tf2_msgs::TFMessage>();
    if (!tf) continue;
    const bool is_static = m.getTopic().find("tf_static") != std::string::npos;
    for (const geometry_msgs::TransformStamped& t : tf->transforms) {
      transforms.setTransform(t, "bag", is_static);
    }
  }

  core::CarmenLog log;
  *skipped_scans = 0;
  rosbag::View scan_view(bag, rosbag::TopicQuery(scan_topic));
  for (const rosbag::MessageInstance& m : scan_view) {
    const sensor_msgs::LaserScan::ConstPtr msg = m.instantiate<sensor_msgs::LaserScan>();
    if (!msg) continue;
    core::CarmenLaserReading reading;
    std::string error;
    if (!ToRangeScan(*msg, &reading.scan, &error)) {
      ++*skipped_scans;
      continue;
    }
    try {
      reading.laser_pose =
          ToPose2d(transforms.lookupTransform(odom_frame, msg->header.frame_id, msg->header.stamp).transform);
    } catch (const tf2::TransformException&) {
      ++*skipped_scans;
      continue;
    }
    reading.sensor_max_range_meters = msg->range_max;
    reading.type = "LaserScan";
    log.laser_readings.push_back(std::move(reading));
  }
  if (log.laser_readings.empty()) {
    throw std::runtime_error(path + ": no sensor_msgs/LaserScan on '" + scan_topic + "' with a transform to '" +
                             odom_frame + "'");
  }
  return log;
}

}  // namespace rl_slam::ros_glue

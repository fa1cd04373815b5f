"""rl_slam: map-less DDPG navigation trained with a SLAM-shaped reward."""

# The generated messages live in catkin's devel space, under another rl_slam/ on sys.path. catkin's relay package
# there joins the two, but puts this directory first on sys.path: a process started with that sys.path (a spawned
# validation worker) imports this package directly, and finds rl_slam.msg only through this line.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)

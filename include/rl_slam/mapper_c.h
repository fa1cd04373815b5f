/* The mapper core behind a C interface, for the Python bindings (rl_slam.env.rbpf_map, through ctypes): no C++
 * type crosses it, so any Python (3.8 on a Noetic robot, the venv here) loads it without being built against it,
 * and no exception crosses it either. One handle is one core::RbpfMapper plus the posterior change filter that
 * mapper_node applies before publishing ~map_posterior; a handle is not thread-safe. */
#ifndef RL_SLAM_MAPPER_C_H_
#define RL_SLAM_MAPPER_C_H_

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rl_slam_mapper rl_slam_mapper;

/* A mapper with the named options (slam_gmapping's parameter names, see core::NamedOptions) over the defaults.
 * NULL if an option is unknown or invalid, with the reason in `error` (NUL-terminated, truncated to error_size). */
rl_slam_mapper* rl_slam_mapper_create(const char* const* names, const double* values, int count, char* error,
                                      size_t error_size);
void rl_slam_mapper_destroy(rl_slam_mapper* mapper);
/* The i-th option name that rl_slam_mapper_create accepts, NULL past the last. */
const char* rl_slam_mapper_option_name(int i);

/* One scan (beam i at angle_min + i * angle_increment, laser frame) with the laser's pose in the odometry frame.
 * Returns the core::AddScanStatus, in the enum's order (0: integrated), or -1 on an internal error. */
int rl_slam_mapper_add_scan(rl_slam_mapper* mapper, double timestamp, double angle_min, double angle_increment,
                            const float* ranges, int num_ranges, double odom_x, double odom_y, double odom_theta);
const char* rl_slam_mapper_status_name(int status);

/* core::RbpfMapper::Relocalize (the laser's pose in the map frame; returns -1 and changes nothing for a non-finite
 * one, else 0) and Reset; a reset also forgets the last passed posterior. */
int rl_slam_mapper_relocalize(rl_slam_mapper* mapper, double x, double y, double theta);
void rl_slam_mapper_reset(rl_slam_mapper* mapper);

/* The filter (core::RbpfMapper::SaveState) and the posterior change filter's reference: rl_slam_mapper_save_state
 * takes them and returns their size in bytes (0 on an internal error), rl_slam_mapper_copy_state then writes them.
 * rl_slam_mapper_load_state takes those, or the filter alone (mapper_node's ~get_state; the posterior change filter
 * then starts anew), and returns 0, or -1 with the reason in `error` and nothing changed. */
size_t rl_slam_mapper_save_state(rl_slam_mapper* mapper);
void rl_slam_mapper_copy_state(const rl_slam_mapper* mapper, char* bytes, size_t capacity);
int rl_slam_mapper_load_state(rl_slam_mapper* mapper, const char* bytes, size_t size, char* error,
                              size_t error_size);
/* Where the filter alone (core::RbpfMapper::SaveState's bytes: what mapper_node's ~get_state gives and ~set_state
 * takes) lies in a state: returns 1 for a filter alone (offset 0, length size), 2 for rl_slam_mapper_save_state's
 * (the filter, then the change filter), writing its offset and length, and 0 for other bytes. Whether the filter is
 * undamaged only loading it tells. */
int rl_slam_mapper_find_filter(const char* bytes, size_t size, size_t* offset, size_t* length);

/* The best particle's laser pose in the map frame, as (x, y, theta). */
void rl_slam_mapper_best_pose(const rl_slam_mapper* mapper, double* pose);
long long rl_slam_mapper_scans_integrated(const rl_slam_mapper* mapper);

/* The best map's confidence P and occupied cells, through mapper_node's change filter (core::PosteriorChangeFilter).
 * Returns 1 if they passed, and then writes P and the number of occupied cells; 0 if they did not; -1 on an
 * internal error. rl_slam_mapper_copy_occupied then writes the passed cells' centres as x0, y0, x1, y1, ... */
int rl_slam_mapper_update_posterior(rl_slam_mapper* mapper, double confidence_threshold,
                                    double occupied_change_threshold, double* confidence, int* num_occupied);
void rl_slam_mapper_copy_occupied(const rl_slam_mapper* mapper, double* xy, int capacity);

#ifdef __cplusplus
}
#endif

#endif /* RL_SLAM_MAPPER_C_H_ */

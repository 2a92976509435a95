#pragma once

// MuJoCo's model and data types by name only (as mujoco/mjmodel.h and mjdata.h declare
// them), so that galileo::sim's headers do not need MuJoCo's: a program that reads or
// changes them includes <mujoco/mujoco.h> itself.
struct mjModel_;
struct mjData_;
typedef struct mjModel_ mjModel;
typedef struct mjData_ mjData;

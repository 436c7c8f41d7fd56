/* avteleop plugin ABI: everything. An integrator includes this one header. */
#ifndef AVT_ABI_H
#define AVT_ABI_H

#include "avt/abi/version.h"
#include "avt/abi/types.h"
#include "avt/abi/host.h"
#include "avt/abi/plugin.h"
#include "avt/abi/entry.h"
#include "avt/abi/ext/log.h"
#include "avt/abi/ext/clock.h"
#include "avt/abi/ext/params.h"
#include "avt/abi/ext/thread_check.h"
#include "avt/abi/ext/cell_state.h"
#include "avt/abi/ext/sim_operator.h"
#include "avt/abi/ext/sim_scene.h"
#include "avt/abi/ext/robot_model.h"
#include "avt/abi/ext/robot.h"
#include "avt/abi/ext/wrench.h"
#include "avt/abi/ext/haptic.h"
#include "avt/abi/ext/depth.h"
#include "avt/abi/ext/controller.h"

#endif /* AVT_ABI_H */

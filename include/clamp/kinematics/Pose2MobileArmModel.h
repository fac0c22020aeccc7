/**
 * @file  Pose2MobileArmModel.h
 * @brief GPMP2's header of this name: Pose2MobileArmModel is defined in Pose2MobileModel.h.
 */
#pragma once

#include <clamp/kinematics/Pose2MobileModel.h>

/**
 * @file  Pose2MobileBaseModel.h
 * @brief GPMP2's header of this name: Pose2MobileBaseModel is defined in Pose2MobileModel.h.
 */
#pragma once

#include <clamp/kinematics/Pose2MobileModel.h>

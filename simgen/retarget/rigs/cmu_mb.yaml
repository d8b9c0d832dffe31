# CMU MotionBuilder-friendly BVH rig (cgspeed release; root Hips, 31 joints, CMU ASF units).
name: cmu_mb
description: CMU Graphics Lab mocap, MotionBuilder-friendly BVH (Hips, LHipJoint, LowerBack, Neck1, ...)
# auto-detection: every name listed here must be a joint of the clip
detect: [Hips, LHipJoint, RHipJoint, LowerBack, Spine1, Neck, Neck1, Head]
# PedRec joint -> source point. "A" is joint A, "A/end" is A's end site, "A+B" the mean of two points,
# a list gives alternatives (the first one the clip has is used).
joints:
  hip_center: LeftUpLeg+RightUpLeg
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  left_knee: LeftLeg
  right_knee: RightLeg
  left_ankle: LeftFoot
  right_ankle: RightFoot
  left_foot_end: LeftToeBase/end
  right_foot_end: RightToeBase/end
  neck: Neck
  head_lower: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
  left_hand_end: [LeftHandIndex1/end, LFingers/end]
  right_hand_end: [RightHandIndex1/end, RFingers/end]
# source joints whose global rotations carry the pelvis, torso and head frames
frames:
  pelvis: Hips
  torso: Spine1
  head: Head

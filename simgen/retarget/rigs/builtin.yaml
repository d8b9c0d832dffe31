# The project's built-in procedural rig (simgen/mocap/rig.py), also as written to BVH by simgen's writer.
name: builtin
description: simgen built-in procedural rig (Hips, Spine, Spine1, Neck, Head, LeftFingers, LeftThumb, ...)
detect: [Hips, LeftUpLeg, RightUpLeg, Spine, Spine1, Neck, Head, LeftFingers, RightFingers, LeftThumb]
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
  left_hand_end: LeftFingers/end
  right_hand_end: RightFingers/end
frames:
  pelvis: Hips
  torso: Spine1
  head: Head

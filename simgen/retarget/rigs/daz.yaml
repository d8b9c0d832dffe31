# CMU mocap in the cgspeed DAZ-friendly BVH release (root "hip", centimetres).
name: daz
description: CMU Graphics Lab mocap, DAZ-friendly BVH (hip, abdomen, chest, lThigh, rShldr, ...)
detect: [hip, abdomen, chest, neck, head, lThigh, rThigh, lShldr, rShldr]
joints:
  hip_center: lThigh+rThigh
  left_hip: lThigh
  right_hip: rThigh
  left_knee: lShin
  right_knee: rShin
  left_ankle: lFoot
  right_ankle: rFoot
  left_foot_end: lFoot/end
  right_foot_end: rFoot/end
  neck: neck
  head_lower: head
  left_shoulder: lShldr
  right_shoulder: rShldr
  left_elbow: lForeArm
  right_elbow: rForeArm
  left_wrist: lHand
  right_wrist: rHand
  left_hand_end: lMid2/end
  right_hand_end: rMid2/end
frames:
  pelvis: hip
  torso: chest
  head: head

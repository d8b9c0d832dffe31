# CMU ASF/AMC skeleton (Acclaim; joint k is the start point of bone k, joint 0 is "root").
name: cmu_asf
description: CMU Graphics Lab mocap, original ASF/AMC files (root, lhipjoint, lfemur, lowerback, ...)
detect: [root, lhipjoint, rhipjoint, lfemur, rfemur, lowerback, upperback, thorax, lowerneck, upperneck, head]
joints:
  hip_center: lfemur+rfemur
  left_hip: lfemur
  right_hip: rfemur
  left_knee: ltibia
  right_knee: rtibia
  left_ankle: lfoot
  right_ankle: rfoot
  left_foot_end: ltoes/end
  right_foot_end: rtoes/end
  neck: lowerneck
  head_lower: head
  left_shoulder: lhumerus
  right_shoulder: rhumerus
  left_elbow: lradius
  right_elbow: rradius
  left_wrist: lwrist
  right_wrist: rwrist
  left_hand_end: lfingers/end
  right_hand_end: rfingers/end
frames:
  pelvis: root
  torso: thorax
  head: head

# SNU-MRL 19-joint retargeted CMU BVH (root "pelvis", centimetres, 30 fps). The rig has no neck joint: its
# "head" joint sits at the neck base and its head bone is short, so the head's end site stands in for head_lower.
name: snu
description: SNU-MRL 19-joint BVH (pelvis, lfemur, thorax, head, lclavicle, lhumerus, ...)
detect: [pelvis, lfemur, rfemur, thorax, head, lclavicle, rclavicle, lhumerus, rhumerus]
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
  neck: head
  head_lower: head/end
  left_shoulder: lhumerus
  right_shoulder: rhumerus
  left_elbow: lradius
  right_elbow: rradius
  left_wrist: lhand
  right_wrist: rhand
  left_hand_end: lhand/end
  right_hand_end: rhand/end
frames:
  pelvis: pelvis
  torso: thorax
  head: head

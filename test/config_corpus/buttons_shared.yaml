# Arm and emergency on one button
# expect: joystick.arm_button: arm_button, disarm_button and emergency_button must be distinct
joystick:
  emergency_button: 7

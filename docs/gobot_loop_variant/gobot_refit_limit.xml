<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Fallback>
          <RobotLastAction_Bubbles name="(robot-last-action bubbles)" />
          <RobotLastAction_Lights name="(robot-last-action lights)" />
          <RobotLastAction_Sounds name="(robot-last-action sounds)" />
          <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
          <RobotLastAction_BubblesLightsSounds name="(robot-last-action bubbles-lights-sounds)" />
          <Sequence>
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_Follow name="(robot-last-action follow)" />
          </Sequence>
        </Fallback>
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <Fallback>
          <InfantActivity_Stationary name="(infant-activity stationary)" />
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
          </Sequence>
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <Inverter>
              <RobotLastAction_Follow name="(robot-last-action follow)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_Bubbles name="(robot-last-action bubbles)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_Lights name="(robot-last-action lights)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_Sounds name="(robot-last-action sounds)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_BubblesLightsSounds name="(robot-last-action bubbles-lights-sounds)" />
            </Inverter>
          </Sequence>
        </Fallback>
        <FollowSounds name="(follow-sounds)" />
      </Sequence>
      <Follow name="(follow)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_Stationary" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Condition ID="InfantWalking" />
    <Action ID="Lights" />
    <Condition ID="RobotLastAction_Bubbles" />
    <Condition ID="RobotLastAction_BubblesLightsSounds" />
    <Condition ID="RobotLastAction_Follow" />
    <Condition ID="RobotLastAction_FollowSounds" />
    <Condition ID="RobotLastAction_KeepAwayBubbles" />
    <Condition ID="RobotLastAction_Lights" />
    <Condition ID="RobotLastAction_Sounds" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>

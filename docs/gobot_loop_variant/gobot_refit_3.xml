<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Fallback>
          <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
          <Sequence>
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_Follow name="(robot-last-action follow)" />
          </Sequence>
          <Sequence>
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_Bubbles name="(robot-last-action bubbles)" />
          </Sequence>
          <Sequence>
            <Inverter>
              <InfantWalking name="(infant-walking)" />
            </Inverter>
            <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          </Sequence>
        </Fallback>
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <Fallback>
          <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
          <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          </Sequence>
          <Sequence>
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          </Sequence>
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
          </Sequence>
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_Bubbles name="(robot-last-action bubbles)" />
          </Sequence>
          <Sequence>
            <InfantActivity_Stationary name="(infant-activity stationary)" />
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_Sounds name="(robot-last-action sounds)" />
          </Sequence>
          <Sequence>
            <InfantActivity_MovingAway name="(infant-activity moving-away)" />
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_BubblesLightsSounds name="(robot-last-action bubbles-lights-sounds)" />
          </Sequence>
          <Sequence>
            <InfantActivity_Stationary name="(infant-activity stationary)" />
            <Inverter>
              <InfantWalking name="(infant-walking)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_Follow name="(robot-last-action follow)" />
            </Inverter>
            <Inverter>
              <RobotLastAction_KeepAway name="(robot-last-action keep-away)" />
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
          </Sequence>
        </Fallback>
        <Follow name="(follow)" />
      </Sequence>
      <FollowSounds name="(follow-sounds)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantActivity_Stationary" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Condition ID="InfantWalking" />
    <Action ID="Lights" />
    <Condition ID="RobotLastAction_Bubbles" />
    <Condition ID="RobotLastAction_BubblesLightsSounds" />
    <Condition ID="RobotLastAction_Follow" />
    <Condition ID="RobotLastAction_FollowSounds" />
    <Condition ID="RobotLastAction_KeepAway" />
    <Condition ID="RobotLastAction_KeepAwayBubbles" />
    <Condition ID="RobotLastAction_Lights" />
    <Condition ID="RobotLastAction_Sounds" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Fallback>
          <RobotLastAction_Bubbles name="(robot-last-action bubbles)" />
          <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
          <Sequence>
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_Sounds name="(robot-last-action sounds)" />
          </Sequence>
          <Sequence>
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_BubblesLightsSounds name="(robot-last-action bubbles-lights-sounds)" />
          </Sequence>
        </Fallback>
        <Lights name="(lights)" />
      </Sequence>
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
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <Fallback>
          <Sequence>
            <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
            <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
          </Sequence>
          <Sequence>
            <InfantActivity_Stationary name="(infant-activity stationary)" />
            <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
            <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          </Sequence>
          <Sequence>
            <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
            <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
            <InfantWalking name="(infant-walking)" />
            <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          </Sequence>
          <Sequence>
            <InfantActivity_Stationary name="(infant-activity stationary)" />
            <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
            <Inverter>
              <InfantWalking name="(infant-walking)" />
            </Inverter>
            <RobotLastAction_Bubbles name="(robot-last-action bubbles)" />
          </Sequence>
        </Fallback>
        <KeepAwayBubbles name="(keep-away-bubbles)" />
      </Sequence>
      <Sequence>
        <InfantActivity_Stationary name="(infant-activity stationary)" />
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <Inverter>
          <InfantWalking name="(infant-walking)" />
        </Inverter>
        <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
        <FollowSounds name="(follow-sounds)" />
      </Sequence>
      <Bubbles name="(bubbles)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Bubbles" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantActivity_Stationary" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Condition ID="InfantWalking" />
    <Action ID="KeepAwayBubbles" />
    <Action ID="Lights" />
    <Condition ID="RobotLastAction_Bubbles" />
    <Condition ID="RobotLastAction_BubblesLightsSounds" />
    <Condition ID="RobotLastAction_Follow" />
    <Condition ID="RobotLastAction_FollowSounds" />
    <Condition ID="RobotLastAction_KeepAwayBubbles" />
    <Condition ID="RobotLastAction_Sounds" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>

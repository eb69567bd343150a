<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <RobotLastAction_FollowSounds name="(robot-last-action follow-sounds)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <Fallback>
          <InfantActivity_MovingAway name="(infant-activity moving-away)" />
          <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
          <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
          <InfantWalking name="(infant-walking)" />
          <Inverter>
            <RobotLastAction_KeepAwayBubbles name="(robot-last-action keep-away-bubbles)" />
          </Inverter>
        </Fallback>
        <Bubbles name="(bubbles)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <KeepAwayBubbles name="(keep-away-bubbles)" />
      </Sequence>
      <FollowSounds name="(follow-sounds)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Bubbles" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Condition ID="InfantWalking" />
    <Action ID="KeepAwayBubbles" />
    <Action ID="Lights" />
    <Condition ID="RobotLastAction_FollowSounds" />
    <Condition ID="RobotLastAction_KeepAwayBubbles" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>

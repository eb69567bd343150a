<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Gobot">
  <BehaviorTree ID="Gobot">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <KeepAway name="(keep-away)" />
      </Sequence>
      <Sequence>
        <Inverter>
          <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        </Inverter>
        <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
        <Bubbles name="(bubbles)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <KeepAwayBubbles name="(keep-away-bubbles)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <Follow name="(follow)" />
      </Sequence>
      <FollowSounds name="(follow-sounds)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Bubbles" />
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Action ID="KeepAway" />
    <Action ID="KeepAwayBubbles" />
  </TreeNodesModel>
</root>

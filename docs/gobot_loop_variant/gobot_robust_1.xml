<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
        <Bubbles name="(bubbles)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantActivity_Stationary name="(infant-activity stationary)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <KeepAwayBubbles name="(keep-away-bubbles)" />
      </Sequence>
      <Sequence>
        <Fallback>
          <InfantActivity_MovingAway name="(infant-activity moving-away)" />
          <InfantWalking name="(infant-walking)" />
        </Fallback>
        <Sounds name="(sounds)" />
      </Sequence>
      <FollowSounds name="(follow-sounds)" />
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
    <Condition ID="InfantWalking" />
    <Action ID="KeepAwayBubbles" />
    <Action ID="Lights" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>

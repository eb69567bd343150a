<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantActivity_Stationary name="(infant-activity stationary)" />
        <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
        <Bubbles name="(bubbles)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <Fallback>
          <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
          <Sequence>
            <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
            <InfantWalking name="(infant-walking)" />
          </Sequence>
        </Fallback>
        <BubblesLightsSounds name="(bubbles-lights-sounds)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <Lights name="(lights)" />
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
    <Action ID="BubblesLightsSounds" />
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
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>

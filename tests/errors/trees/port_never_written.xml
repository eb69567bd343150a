<root BTCPP_format="4">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <ThinkWhatToSay text="{the_answer}"/>
      <SaySomething message="{the_anwser}"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="ThinkWhatToSay"><output_port name="text"/></Action>
    <Action ID="SaySomething"><input_port name="message"/></Action>
  </TreeNodesModel>
</root>

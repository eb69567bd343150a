<root BTCPP_format="4" main_tree_to_execute="Prompt">
  <BehaviorTree ID="Prompt">
    <Fallback>
      <ResponseCorrect name="(response correct)"/>
      <Prompt name="(prompt)" level="{prompts}"/>
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="ResponseCorrect"/>
    <Action ID="Prompt"><input_port name="level"/></Action>
  </TreeNodesModel>
</root>

<?xml version="1.0" encoding="UTF-8"?>
<!-- Paper Table II, scenario S1, truck T1: stops in delivery order; loaded last stop first. -->
<truck-order truck="Truck-1" id="S1-T1">
  <stop>
    <pallet type="A" count="2"/>
    <pallet type="B" count="3"/>
    <pallet type="C" count="1"/>
  </stop>
</truck-order>

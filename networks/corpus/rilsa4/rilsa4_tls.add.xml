<?xml version="1.0" encoding="UTF-8"?>
<add>
    <tlLogic id="0" type="static" programID="own" offset="0">
        <phase duration="4" state="rrrrrrrrorrr"/>
        <phase duration="1" state="rrrGGGrrorrr"/>
        <phase duration="35" state="rrrGGgrroGGg"/>
        <phase duration="1" state="rrrGGgrroyyy"/>
        <phase duration="2" state="rrryyyrroyyy"/>
        <phase duration="1" state="rrryyyrrorrr"/>
        <phase duration="6" state="rrrrrrrrorrr"/>
        <phase duration="8" state="rrrrrrGGGrrr"/>
        <phase duration="3" state="rrrrrrGGorrr"/>
        <phase duration="13" state="GGgrrrGGorrr"/>
        <phase duration="1" state="yyyrrryyorrr"/>
        <phase duration="2" state="yyyrrryyorrr"/>
        <phase duration="3" state="rrrrrrrrorrr"/>
    </tlLogic>
</add>

